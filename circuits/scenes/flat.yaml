# The plane z = 0: the world of every run that names no scene (and of every run before scenes
# existed; runs on it are bit-identical to those). Its contact coefficients are the body's
# (hector.yaml physics.ground).
scene: flat
description: the level plane z = 0, with the body's ground friction
source: "nwn: the ground of the authors' simulator (RobotSim: a plane, friction 1.0)"
ground: {type: flat}
