# The paper's scenario with explicit communication (the baseline, docs/COMMS.md): an acoustic
# channel between the modems (the slowest preset, uvms_acomms) and the leader broadcasting its
# planned trajectory state; the followers use it in place of their estimate while it is fresh.
include:
  - paper_4uvms.yaml
  - ../params/modem_200bps.yaml
name: paper_4uvms_explicit
controller:
  communication: explicit
