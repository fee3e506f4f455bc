# A user's own arm: run it with `safeadmit run docs/examples/my_arm.yaml`.
# Everything left out keeps the paper-tracking defaults; per-axis lists have one
# value per task axis (three here). Replace `model` with the path of your URDF (or a
# package:// URL with a package_map entry), and the frames with your arm's.
name: my-arm
description: "A 3-DOF spatial arm with gravity in a 3-D box."
arm: !UrdfArm
  model: package://safeadmit_drake/spatial_3dof_arm.urdf   # or /path/to/my_arm.urdf
  base_frame: base
  end_effector_frame: tool
  end_effector_point: [0.0, 0.0, 0.0]     # ξ in the end-effector frame
  task_origin: [0.35, 0.0, 0.25]          # the centre of the safe box, in the base frame
  task_axes: [x, y, z]
  gravity: [0.0, 0.0, -9.81]
  initial_guess: [0.0, 0.6, -1.2]         # where InverseKinematics starts
duration: 30.0
controllers: [proposed]
desired_position: [0.0, 0.0, 0.0]         # ξ_d, from task_origin
bound: {offset: [0.1, 0.1, 0.1], amplitude: [0.01, 0.0, 0.0], frequency: [-0.75, 0.0, 0.0], phase: [0.0, 0.0, 0.0]}
admittance: {mass: [1.0, 1.0, 1.0], damping: [15.0, 15.0, 15.0], stiffness: [10.0, 10.0, 10.0]}
force: {profile: paper-smooth, amplitude: [0.6, 0.0, 0.0]}
disturbance: {gain: [1.0, 1.0, 1.0]}
proposed:
  compliant: {stiffness: [10.0, 10.0, 10.0], damping: [15.0, 15.0, 15.0]}
  stiff: {stiffness: [40.0, 40.0, 40.0], damping: [50.0, 50.0, 50.0]}
  force_bound: [1.2, 1.2, 1.2]
  adaptation_rate: [10.0, 8.0, 8.0]
