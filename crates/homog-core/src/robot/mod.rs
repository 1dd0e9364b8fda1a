//! Fixed-camera calibration from a cylindrical robot (seed 001): ellipse fit to the robot's
//! top rim, closed-form pose of a circle of known radius, the camera's height, tilt, pan and
//! roll from two or more robot positions, the floor map (virtual map) and localisation.
