"""seamgen trainer: PyTorch reference model, data loading, training, export."""
