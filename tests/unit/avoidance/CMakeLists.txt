# unit tests of avoidance
