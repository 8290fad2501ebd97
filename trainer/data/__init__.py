"""seamgen dataset build: fetch game art, read mesh formats, write OBJ."""
