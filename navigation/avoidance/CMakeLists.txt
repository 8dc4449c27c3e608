# navigation/avoidance — module targets (filled by its owner).
