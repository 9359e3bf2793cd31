# Sea water and gravity (docs/MODEL.md section 8).
water:
  density_kg_m3: 1027.0     # sea water, ITTC / UNESCO typical value at 10 C, 35 PSU
  gravity_m_s2: 9.81        # standard gravity, rounded
  sound_speed_m_s: 1500.0   # speed of sound in sea water (about 1450-1550 m/s with temperature, salinity, depth); USBL travel time
