# navigation/mission — module targets (filled by its owner).
