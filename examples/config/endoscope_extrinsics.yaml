# The simulated stereo endoscope's extrinsics: X_right = rotation · X_left + translation [m].
# A 5.5 mm baseline and 0.02 rad of vergence about y (Ry(−0.02)).
rotation:
  rows: 3
  cols: 3
  data: [0.999800006666578, 0.0, -0.019998666693333, 0.0, 1.0, 0.0, 0.019998666693333, 0.0, 0.999800006666578]
translation:
  rows: 3
  cols: 1
  data: [-0.0055, 0.0, 0.0]
