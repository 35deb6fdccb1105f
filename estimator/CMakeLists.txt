# Parameter estimator (sampler, database, descriptors, FLANN index, query, refinement): later issues.
