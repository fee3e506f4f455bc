# A Universal Robots UR5 (6 joints) from example-robot-data, its URDF unmodified: like most ROS
# descriptions it welds base_link to its own `world` link, and that weld is the base pose. The
# tool flange (tool0) holds a point 0.4 m ahead of the base at 0.4 m height, in a 3-D box whose
# x half-width breathes, under a push in x and y. Needs the robots extra (example-robot-data).
# Run it with `safeadmit run docs/examples/ur5.yaml`.
name: ur5-box
description: "UR5 from example-robot-data, 3-D task space with gravity: a push toward two walls of a time-varying box."
arm: !UrdfArm
  model: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
  package_map:
    example-robot-data: dist://example-robot-data/cmeel.prefix/share/example-robot-data
  base_frame: base_link
  end_effector_frame: tool0
  task_origin: [0.4, 0.1, 0.4]            # the centre of the safe box, in the base frame
  task_axes: [x, y, z]
  gravity: [0.0, 0.0, -9.81]
  initial_guess: [0.0, -1.2, 1.6, -1.97, -1.57, 0.0]
duration: 30.0
controllers: [proposed]
desired_position: [0.0, 0.0, 0.0]
bound: {offset: [0.12, 0.10, 0.10], amplitude: [0.02, 0.0, 0.0], frequency: [0.5, 0.0, 0.0], phase: [0.0, 0.0, 0.0]}
admittance: {mass: [1.0, 1.0, 1.0], damping: [15.0, 15.0, 15.0], stiffness: [10.0, 10.0, 10.0]}
force: {profile: paper-smooth, amplitude: [0.8, 0.6, 0.0]}
disturbance: {gain: [1.0, 1.0, 1.0]}
proposed:
  compliant: {stiffness: [10.0, 10.0, 10.0], damping: [15.0, 15.0, 15.0]}
  stiff: {stiffness: [40.0, 40.0, 40.0], damping: [50.0, 50.0, 50.0]}
  force_bound: [1.6, 1.2, 1.2]
  adaptation_rate: [10.0, 8.0, 8.0]
