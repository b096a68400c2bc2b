"""Where results live: the repository's paths (`paths`) and the results kept on disk
(`cache`). The lowest layer: it imports nothing else of the package."""
