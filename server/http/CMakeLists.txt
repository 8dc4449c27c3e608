# server/http — module targets (filled by its owner).
