# Paper Fig. 11: bifurcation diagram over pinion speed, 1000-9000 rpm, Table 1 drive, with the
# paper's coupled loop (§3, Fig. 10): LTCA under thermal EHL at the dynamic mesh force of each
# phase, iterated with the dynamics to max|dF|/max|F| <= 1e-3 (docs/coupled-loop.md). The EHL
# maps cover the sweep's speed range (built once, cached), at five speeds: with three, their
# friction misses the self-check's 3 % between speeds (5.4-5.6 %; the build then adds the two
# middle speeds itself, 33 min in all); with five it passes. Along the path 18 positions (the
# default is 24): interpolated at the 1439 converged entries of a 24-position map (direct solves,
# scripts/cross_check_maps.py) the 18-position map is off by at most 0.69 % in local approach
# (p99 0.31 %) and in friction by 0.90 % at the 99th percentile, at most 1.3 % except at
# 1010 N and 9000 rpm (1.8-4.5 %: the map's one unconverged entry is there, filled from its
# column's loads); the sweep gives the same classes at all 161 speeds, mean k_m within 0.21 %.
# A cold first build takes about 18 min on two idle cores (90 map columns; 1102 s measured
# 2026-12-24, 1623 s with 24 positions), the sweep then 40-55 s; the isothermal model
# (--set mesh.local_contact=ehl) builds in minutes.
base: paper_table1.yaml
mesh:
  source: ltca
  local_contact: thermal-ehl
  map_speeds: 5        # 1000-9000 rpm in factors of 1.73 (see above)
  map_positions: 18    # 9 per branch (see above)
sweep:
  key: operating.pinion_speed_rpm
  start: 1000.0
  stop: 9000.0
  points: 161          # 50 rpm steps
  spacing: linear
