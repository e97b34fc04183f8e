# The simulated stereo endoscope's left camera (ROS camera_info convention; fulcrum-demo part c and
# the visual-servoing simulation). 640×480, f = 800 px, the lens' radial distortion.
image_width: 640
image_height: 480
camera_name: endoscope/left
camera_matrix:
  rows: 3
  cols: 3
  data: [800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.25, 0.08, 0.0, 0.0, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [800.0, 0.0, 320.0, 0.0, 0.0, 800.0, 240.0, 0.0, 0.0, 0.0, 1.0, 0.0]
