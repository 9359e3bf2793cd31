# Acoustic modem preset: a small, low-rate modem class (docs/COMMS.md, "Modem presets").
comms:
  modem:
    name: 640bps
    source: "class of the WHOI Micro-Modem's lower PSK rates; a Blueprint SeaTrac X150's data rate is lower still (of the order of 100 bit/s); rate and frame size round figures, overheads estimates"
    bit_rate_bps: 640.0
    max_payload_bytes: 64
    header_bytes: 4             # estimate
    overhead_s: 0.25            # preamble, synchronisation, guard (estimate)
    max_range_m: 1000.0
    range_loss_width_m: 100.0
  loss_rate: 0.0
controller:
  explicit:
    period_s: 1.0               # one 32-byte frame takes 0.70 s
    max_age_s: 5.0
