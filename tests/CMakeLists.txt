# cross-service tests
