# The paper's scenario, lean (nothing is sent), with the acoustic channel present: the same
# motion as paper_4uvms, through uvms_acomms (docs/COMMS.md).
include:
  - paper_4uvms.yaml
  - ../params/modem_200bps.yaml
name: paper_4uvms_lean_acomms
