# navigation/slam — module targets (filled by its owner).
