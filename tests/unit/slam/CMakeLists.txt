# unit tests of slam
