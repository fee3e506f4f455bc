"""The scenario file of a 3-axis URDF arm that the arm tests share."""


def arm_scenario(urdf, **arm):
    """A scenario file for a 3-axis arm from ``urdf``, the push on x from t = 10 s."""
    fields = {
        "model": str(urdf),
        "base_frame": "base",
        "end_effector_frame": "tool",
        "task_origin": "[0.35, 0.0, 0.25]",
        "task_axes": "[x, y, z]",
        "gravity": "[0.0, 0.0, -9.81]",
        "initial_guess": "[0.0, 0.6, -1.2]",
        **arm,
    }
    lines = "\n".join(f"  {key}: {value}" for key, value in fields.items())
    three, zeros = "[1.0, 1.0, 1.0]", "[0.0, 0.0, 0.0]"
    return f"""name: user-arm
arm: !UrdfArm
{lines}
desired_position: [0.0, 0.0, 0.0]
bound: {{offset: [0.1, 0.1, 0.1], amplitude: {zeros}, frequency: {zeros}, phase: {zeros}}}
admittance: {{mass: {three}, damping: [15.0, 15.0, 15.0], stiffness: [10.0, 10.0, 10.0]}}
force: {{profile: paper-smooth, amplitude: [0.6, 0.0, 0.0]}}
disturbance: {{gain: {three}}}
proposed:
  compliant: {{stiffness: [10.0, 10.0, 10.0], damping: [15.0, 15.0, 15.0]}}
  stiff: {{stiffness: [40.0, 40.0, 40.0], damping: [50.0, 50.0, 50.0]}}
  force_bound: [1.2, 1.2, 1.2]
  adaptation_rate: [10.0, 8.0, 8.0]
"""
