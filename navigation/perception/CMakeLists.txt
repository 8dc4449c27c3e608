# navigation/perception — module targets (filled by its owner).
