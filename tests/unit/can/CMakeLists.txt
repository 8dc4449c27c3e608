# unit tests of can
