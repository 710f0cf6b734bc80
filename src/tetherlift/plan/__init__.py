"""Formation planning: what each UAV should track."""
