"""Parameter sets: the one-joint set a campaign checks, its configuration file, the robot
sets read from a URDF, and the kernel a set's states are judged against."""
