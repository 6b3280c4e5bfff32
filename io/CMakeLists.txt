# Libraries of this room are added here as they arrive (see README.md).
