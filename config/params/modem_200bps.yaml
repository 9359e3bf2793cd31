# Acoustic modem preset: a low-power, robust-modulation class (FSK-like), the slowest
# (docs/COMMS.md, "Modem presets").
comms:
  modem:
    name: 200bps
    source: "low-power class (FSK modes of the order of 100-200 bit/s, e.g. the WHOI Micro-Modem's FSK rate, low-power USBL/modem combos); all figures estimates of the class"
    bit_rate_bps: 200.0
    max_payload_bytes: 32
    header_bytes: 2             # estimate
    overhead_s: 0.5             # long preamble for robustness (estimate)
    max_range_m: 1000.0
    range_loss_width_m: 100.0
  loss_rate: 0.0
controller:
  explicit:
    period_s: 2.0               # one 32-byte frame takes 1.86 s
    max_age_s: 10.0
