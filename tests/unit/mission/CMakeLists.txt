# unit tests of mission
