# unit tests of ws
