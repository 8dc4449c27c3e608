# navigation/mapping — module targets (filled by its owner).
