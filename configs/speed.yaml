# Paper Fig. 11: bifurcation diagram over pinion speed, 1000-9000 rpm, Table 1 drive, with the
# paper's coupled loop (§3, Fig. 10): LTCA under thermal EHL at the dynamic mesh force of each
# phase, iterated with the dynamics to max|dF|/max|F| <= 1e-3 (docs/coupled-loop.md). The EHL
# maps cover the sweep's speed range (built once, cached). A cold first build takes about 15 min
# on two idle cores (78 map columns), 28 min when the self-check refines the loads (measured
# 2026-12-16), the sweep then 44 s; the isothermal model (--set mesh.local_contact=ehl) builds
# in about a minute.
base: paper_table1.yaml
mesh:
  source: ltca
  local_contact: thermal-ehl
sweep:
  key: operating.pinion_speed_rpm
  start: 1000.0
  stop: 9000.0
  points: 161          # 50 rpm steps
  spacing: linear
