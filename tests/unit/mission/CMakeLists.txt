# unit tests of mission
bisnav_add_test(mission_workflow_test SOURCES mission_workflow_test.cpp LIBS bisnav_mission)
