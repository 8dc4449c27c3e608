# unit tests of planning
