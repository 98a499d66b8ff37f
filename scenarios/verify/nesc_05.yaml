# NESC six-degree-of-freedom check case 5 (NASA/TM-2015-218675, atmospheric case 05).
# Dropped sphere with drag over a round rotating Earth, spinning at 10, 20, 30 deg/s: the Earth's rotation.
# The check case's table in SI units (1 ft = 0.3048 m, 1 slug = 14.59390294 kg); flown by `ltv verify`.
name: nesc_05
description: "NESC check case 5: Dropped sphere with drag over a round rotating Earth, spinning at 10, 20, 30 deg/s: the Earth's rotation."
earth:
  model: round                 # a sphere, inverse-square gravity, turning
  radius_m: 6371007.384655201  # 20,902,255.199 ft
  gm_m3ps2: 398600480106885.44 # 1.407644311e16 ft^3/s^2
  rotating: true
  rotation_radps: 7.292115e-5
body:
  enabled: true
  check_case: Atmos_05
  mass_kg: 14.593902937206362   # 1 slug
  inertia_kgm2: [4.880944613993042, 4.880944613993042, 4.880944613993042]   # 3.6 slug ft^2 each
  inertia_products_kgm2: [0.0, 0.0, 0.0]
  reference_area_m2: 0.018241465452480003   # 0.1963495 ft^2
  span_m: 1.0
  chord_m: 1.0
  cd: 0.1
  latitude_deg: 0.0
  longitude_deg: 0.0
  altitude_m: 9144.0           # 30,000 ft above the ellipsoid
  velocity_ned_mps: [0.0, 0.0, 0.0]
  velocity_relative_to: earth  # at rest relative to the Earth
  euler_deg: [0.0, 0.0, 0.0]   # yaw, pitch, roll from local north-east-down
  rates_dps: [10.0, 20.0, 30.0]  # p, q, r
  rates_relative_to: inertial
  duration_s: 30.0
  step_s: 0.02
run:
  record_every: 5              # the reference's 0.1 s
