# Broken assumption: a large model mismatch: masses and inertias ±50 %, lengths ±15 %.
description: "a large model mismatch: masses and inertias ±50 %, lengths ±15 %."
horizon: 10.0
force: {bumps: 2, peak: {low: 0.5, high: 1.0}, half_width: {low: 0.4, high: 1.2}, hold: {low: 1.0, high: 4.0}, rate_bound: 4.0}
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
  mass_scale: {low: 0.5, high: 1.5}
  inertia_scale: {low: 0.5, high: 1.5}
  length_scale: {low: 0.85, high: 1.15}
