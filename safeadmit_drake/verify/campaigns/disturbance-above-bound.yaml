# Broken assumption: the disturbance above D (3 to 10 D), slow enough (0.5 to 10 rad/s) that the
# admittance passes it.
description: "the disturbance above D: 3 to 10 D at 0.5 to 10 rad/s."
horizon: 10.0
force: {bumps: 2, peak: {low: 0.5, high: 1.0}, half_width: {low: 0.4, high: 1.2}, hold: {low: 1.0, high: 4.0}, rate_bound: 4.0}
disturbance:
  amplitude: {low: 3.0, high: 10.0}
  noise_share: {low: 0.0, high: 0.5}
  frequency: {low: 0.5, high: 10.0}
  start: {low: 0.0, high: 0.6}
  length: {low: 0.2, high: 0.4}
bound:
  offset_scale: {low: 0.95, high: 1.1}
  amplitude: {low: 0.0, high: 0.015}
  frequency: {low: -1.0, high: 1.0}
  phase: {low: 0.0, high: 6.283185307179586}
desired: {low: -0.9, high: 0.9}
model_error:
  mass_scale: {low: 0.98, high: 1.02}
  inertia_scale: {low: 0.98, high: 1.02}
  length_scale: {low: 0.995, high: 1.005}
