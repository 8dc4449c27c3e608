# unit tests of perception
