# One lubricated contact of the Table 1 drive at 3000 rpm and 400 N m, a little off the pitch
# point (facegear ehl configs/contact.yaml). Radii and velocities are the TCA's at that contact
# (facegear tca configs/paper_table1.yaml, point 135 of 200): x along the minor axis of the
# contact ellipse (R_a), y along its major axis (R_b); the entrainment runs 15 degrees off x.
contact:
  load_n: 9000.0                    # about the static mesh force T / r_b = 400 / 0.0417 m
  radius_x_mm: 20.22                # equivalent radius R_a across the contact line (Eq. 9)
  radius_y_mm: 4089.0               # equivalent radius R_b along the contact line
  velocity_1_m_s: [6.644, -1.828]   # pinion surface
  velocity_2_m_s: [5.838, -1.803]   # face-gear surface (slide-to-roll 0.13 along x)
body_1:                       # pinion, Table 1 steel
  youngs_modulus_pa: 2.1e11
  poisson_ratio: 0.3
  density_kg_m3: 7850
  specific_heat_j_per_kg_k: 470
  thermal_conductivity_w_per_m_k: 46
body_2:                       # face gear, Table 1 steel
  youngs_modulus_pa: 2.1e11
  poisson_ratio: 0.3
  density_kg_m3: 7850
  specific_heat_j_per_kg_k: 470
  thermal_conductivity_w_per_m_k: 46
lubricant:                    # Table 1
  viscosity_pa_s: 0.04
  pressure_viscosity_1_per_pa: 2.2e-8
  density_kg_m3: 870
  specific_heat_j_per_kg_k: 2000
  thermal_conductivity_w_per_m_k: 0.14
  temperature_viscosity_1_per_k: 0.0476
  eyring_stress_pa: 1.0e7
  ambient_temperature_c: 40
  viscosity_model: roelands
  density_model: dowson-higginson
  rheology: eyring
numerics:
  grid: 129                   # nodes per side on the finest level
  thermal: false
