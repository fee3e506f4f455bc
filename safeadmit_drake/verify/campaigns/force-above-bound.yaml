# Broken assumption: the human force above f̄ (1.5 to 4 f̄), with a rate bound of 20 N/s.
description: "the human force above f̄ (1.5 to 4 f̄), with a rate bound of 20 N/s."
horizon: 10.0
force: {bumps: 2, peak: {low: 1.5, high: 4.0}, half_width: {low: 0.4, high: 1.2}, hold: {low: 1.0, high: 4.0}, rate_bound: 20.0}
disturbance:
  amplitude: {low: 0.0, high: 0.9}
  noise_share: {low: 0.0, high: 0.5}
  frequency: {low: 0.5, high: 60.0}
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
