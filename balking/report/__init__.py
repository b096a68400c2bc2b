"""What the notebooks show: figures (`figures`, the `figures` extra) and the notebooks'
parameter checks and computed prose (`notebook`). The top layer."""
