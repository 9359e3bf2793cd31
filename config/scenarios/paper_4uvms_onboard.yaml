# The paper's scenario on raw sensor buses: the plant publishes each vehicle's IMU, DVL, depth,
# AHRS and USBL (the "typical" grade: a BlueROV2 Heavy with an A50-class DVL), and one
# uvms_nav per vehicle fuses them into <V>_NAV. Everything else as paper_4uvms.yaml.
include:
  - paper_4uvms.yaml
  - ../params/sensors_typical.yaml
name: paper_4uvms_onboard
sensors:
  nav: {source: onboard}
