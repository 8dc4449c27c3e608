# server/ws — module targets (filled by its owner).
