# README default: the coupled LTCA / EHL / dynamics loop of the paper (Fig. 10) on the Table 1
# drive with a rough face gear, over 5000-9000 rpm where its mesh mode is met: 41 speeds at
# 100 rpm steps. The local contact is the isothermal EHL (its maps build in about a minute);
# configs/speed.yaml runs the paper's thermal EHL, whose maps over 1000-9000 rpm take longer
# to build (24-28 min on two cores).
# Measured (2 cores, 2026-12-23): cold first run 89 s (maps 75 s, sweep 14 s), warm 16 s.
# Classes: period-1 5000-6600, period-11 6700, period-6 6800, period-1 6900, chaos 7000 and
# 7200-7300, period-2 7400, period-9 7600, chaos 7700, period-34 7800, quasi-periodic 7900,
# period-2 8000-9000 rpm; 7100 and 7500 unresolved (conflicting evidence for the classifier,
# docs/reading-results.md). 11 points end not_converged: chaotic and long-period ones (6700-6800,
# 7000-7200, 7700), whose phase-mean force carries the sampling noise of the attractor
# (docs/coupled-loop.md), and period-1/-2 points next to a bifurcation (6300-6600 below the
# Neimark-Sacker at ~6650 rpm, 8600), where the loop contracts slowly.
base: paper_table1.yaml
dynamics:
  transmission_error_um: 30.0              # an unground face gear
  transmission_error_harmonics: [1.0, 0.5] # with half as much at twice the mesh frequency
  mesh_damping_ratio: 0.04
mesh:
  source: ltca
  local_contact: ehl
sweep:
  key: operating.pinion_speed_rpm
  start: 5000.0
  stop: 9000.0
  points: 41
  spacing: linear
