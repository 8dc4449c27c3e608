# Debian package and systemd unit.
