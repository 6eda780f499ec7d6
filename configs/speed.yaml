# Paper Fig. 11: bifurcation diagram over pinion speed, 1000-9000 rpm, Table 1 drive, with the
# paper's coupled loop (§3, Fig. 10): LTCA under thermal EHL at the dynamic mesh force of each
# phase, iterated with the dynamics to max|dF|/max|F| <= 1e-3 (docs/coupled-loop.md). The EHL
# maps cover the sweep's speed range (built once, cached), at five speeds: with three, their
# friction misses the self-check's 3 % between speeds (5.4-5.6 %; the build then adds the two
# middle speeds itself, 33 min in all); with five it passes (0.12 % approach, 2.5 % friction). A
# cold first build takes 24-28 min on two idle cores (126 map columns; 1435 s measured
# 2026-12-16, 1695 s and 1623 s on 2026-12-23: the machine's speed varies by more than the
# code's gains), the sweep then 40-55 s; the isothermal model (--set mesh.local_contact=ehl) builds in minutes.
base: paper_table1.yaml
mesh:
  source: ltca
  local_contact: thermal-ehl
  map_speeds: 5        # 1000-9000 rpm in factors of 1.73 (see above)
sweep:
  key: operating.pinion_speed_rpm
  start: 1000.0
  stop: 9000.0
  points: 161          # 50 rpm steps
  spacing: linear
