# Regime map of the paper's model (issue 14): the calibrated Table 1 drive
# (paper_calibrated.yaml) with the coupled thermal-EHL LTCA loop of speed.yaml at every point,
# pinion speed (Fig. 11 range) along x, pinion support stiffness (Fig. 12 range) across the rows.
# facegear map configs/map_coupled.yaml -o map.h5 --jobs 2 --continuation up
# The EHL maps are those of speed.yaml (same drive, oil, speed range, 5 speeds, 18 positions):
# built once (18.5 min cold on two cores), then shared through the cache; with them warm the
# 41 x 41 map takes 6.4 min on two cores (2026-12-24). docs/maps-and-bifurcations.md reads it.
base: paper_calibrated.yaml
mesh:
  source: ltca
  local_contact: thermal-ehl
  map_speeds: 5
  map_positions: 18
map:
  x: {key: operating.pinion_speed_rpm, start: 1000.0, stop: 9000.0, points: 41}
  y: {key: supports.pinion.stiffness_n_per_m, start: 5.0e8, stop: 2.0e9, points: 41}
