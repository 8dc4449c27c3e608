# drivers/sim — module targets (filled by its owner).
