# drivers/can — module targets (filled by its owner).
