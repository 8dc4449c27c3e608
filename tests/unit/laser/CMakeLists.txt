# unit tests of laser
