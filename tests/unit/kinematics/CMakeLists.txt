# unit tests of kinematics
