# NESC six-degree-of-freedom check case 9 (NASA/TM-2015-218675, atmospheric case 09).
# Sphere with drag launched ballistically eastward along the equator (sqrt(2) x 1000 ft/s, 45 deg from vertical): the translational equations.
# The check case's table in SI units (1 ft = 0.3048 m, 1 slug = 14.59390294 kg); flown by `ltv verify`.
name: nesc_09
description: "NESC check case 9: Sphere with drag launched ballistically eastward along the equator (sqrt(2) x 1000 ft/s, 45 deg from vertical): the translational equations."
earth:
  model: wgs84                 # WGS-84 ellipsoid, rotating, J2 gravity (the check cases' planet)
  rotating: true
  rotation_radps: 7.292115e-5
  gm_m3ps2: 3.986004418e+14
  j2: 1.08262982e-3
  semi_major_axis_m: 6378137.0
  inverse_flattening: 298.257223563
body:
  enabled: true
  check_case: Atmos_09
  mass_kg: 14.593902937206362   # 1 slug
  inertia_kgm2: [4.880944613993042, 4.880944613993042, 4.880944613993042]   # 3.6 slug ft^2 each
  inertia_products_kgm2: [0.0, 0.0, 0.0]
  reference_area_m2: 0.018241465452480003   # 0.1963495 ft^2
  span_m: 1.0
  chord_m: 1.0
  cd: 0.1
  latitude_deg: 0.0
  longitude_deg: 0.0
  altitude_m: 0.0              # launched from the ellipsoid
  velocity_ned_mps: [0.0, 304.8, -304.8]   # 1000 ft/s up and 1000 ft/s along the heading
  velocity_relative_to: earth
  euler_deg: [90.0, 0.0, 0.0]  # yaw, pitch, roll from local north-east-down
  rates_dps: [0.0, 0.0, 0.0]
  rates_relative_to: earth   # no rotation relative to the launch platform
  duration_s: 30.0
  step_s: 0.02
run:
  record_every: 5              # the reference's 0.1 s
