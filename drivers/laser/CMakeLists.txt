# drivers/laser — module targets (filled by its owner).
