# navigation/control — module targets (filled by its owner).
