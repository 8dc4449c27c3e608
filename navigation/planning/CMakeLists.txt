# navigation/planning — module targets (filled by its owner).
