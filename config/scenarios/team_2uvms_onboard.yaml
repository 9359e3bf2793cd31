# team_2uvms on raw sensor buses and onboard navigation (the "typical" grade; see
# paper_4uvms_onboard.yaml).
include:
  - team_2uvms.yaml
  - ../params/sensors_typical.yaml
name: team_2uvms_onboard
sensors:
  nav: {source: onboard}
