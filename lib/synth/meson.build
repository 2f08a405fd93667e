# SPDX-License-Identifier: MIT
# synth: the agent, frame by frame: oscillators, the plan, the mixed signals, the body, the
# feet and the reach.
libprim_sources += files(
  'agent.c',
  'approach.c',
  'body.c',
  'feet.c',
  'hopf.c',
  'limb.c',
  'mix.c',
  'planner.c',
  'reach.c',
  'slot.c',
)
