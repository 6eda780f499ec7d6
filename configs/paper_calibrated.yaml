# The Table 1 drive with the parameters the paper leaves out calibrated against its
# Figs. 11 and 12 (scripts/calibrate_paper.py): each value marked 'calibrated' was
# searched within the stated physical bounds for the best joint agreement score.
# search: 480 coarse evaluations, 132 min on 2 cores (2026-12-24), with the THERMAL local model
# (the configs' default): 40 min at the static force, then the coupled loop; --seed 29. The
# budget was 120 min: the last generation of each stage overran it (fixed since: a generation
# runs only if it fits). The isothermal calibration before it scored speed 0.719, stiffness
# 0.600 (jointly worse: the objective 1 - (mean + min)/2 was 0.370, now 0.318).
# agreement scores at the search: speed 0.662, stiffness 0.742; after the LTCA change c47a7e2
# (C1 deflection laws beyond the maps' loads): speed 0.658, stiffness 0.735
base: paper_table1.yaml
dynamics:
  transmission_error_um: 37.57   # calibrated in [2, 40]: amplitude of the static transmission error at the mesh frequency: ground aerospace gears of m = 4 mm (ISO 1328-1 grade 4-6, single-flank tooth-to-tooth deviation ~4-12 um) up to a shaped, unground face gear (~30-40 um)
  transmission_error_harmonics: [1, 0.6797, 0.008212]   # calibrated: 2nd in [-0.8, 0.8], 3rd in [-0.5, 0.5] of the first (measured TE spectra, Smith 2003)
  mesh_damping_ratio: 0.06209   # calibrated in [0.02, 0.1]: viscous mesh damping ratio: 0.02-0.10 is the range used for lubricated gear meshes in the backlash-dynamics literature (Kahraman & Singh, J. Sound Vib. 146, 1991)
  half_backlash_um: 62.25   # calibrated in [25, 100]: half of the normal backlash: ISO/TR 10064-2 gives a minimum of ~0.19 mm for m = 4 mm at ~200 mm centre distance, tight aerospace drives run ~0.05-0.1 mm: 0.05-0.2 mm total
supports:
  pinion:
    stiffness_n_per_m: 1.18e+09   # calibrated for Fig. 11 (Fig. 12 sweeps it): pinion support of the speed sweep (Fig. 11), which the paper does not state: the range of its own Fig. 12 sweep
    damping_ratio: 0.04368   # calibrated in [0.01, 0.08]: damping ratio of rolling-element bearing supports in a housing, both gears: 1-8 %, the range of geared-rotor models with bearings (Kahraman & Singh 1991 use 2-5 %)
  face_gear:
    stiffness_n_per_m: 6.873e+08   # calibrated in [3e+08, 3e+09]: face-gear radial support through its bearing pair and web: the 1e8-1e10 N/m range of gear-dynamics models (Kahraman 1994; the paper's own pinion range 5e8-2e9), narrowed to a decade around the pinion's
    damping_ratio: 0.04368   # calibrated: the same bearing damping as the pinion's
blank:
  pinion_inertia_kg_m2: 0.001454   # calibrated in [0.0008, 0.005]: pinion polar inertia: from a ring between the root circle and a 20 mm bore over the face width (~0.8e-3) to a pinion with an integral shaft of about three face widths (~5e-3 kg m^2); the config's blank gives 1.37e-3
  face_gear_inertia_kg_m2: 0.3757   # calibrated in [0.15, 0.6]: face-gear polar inertia: a steel web from a 60 mm bore to the 189 mm outer radius, 10-40 mm thick (0.15-0.6 kg m^2); the config's 20 mm gives 0.31
