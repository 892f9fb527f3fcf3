include: cycle_c.yaml
base:
  torso: {width: 32}
