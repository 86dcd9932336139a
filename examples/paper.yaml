# The actuator of Hajiesmaili et al. (the paper in shared/seed): 31 mm disk,
# 30 mm electrodes, 12 x 61 um layers (10 active), 15 printed rings.
actuator:
  radius: 15.5e-3
  electrode_radius: 15.0e-3
  layers: 12
  active_layers: 10
  layer_thickness: 61e-6
elastomer:
  model: neohookean
  shear_modulus: 327e3
  bulk_ratio: 100
  jlim: 5.7
  permittivity: 8
rings:
  count: 15
  width: 200e-6
  height: 50e-6
  profile: segment
  shear_modulus: 136e6
voltage:
  max: 3000
  steps: 30
  report: [1000, 2000, 3000]
