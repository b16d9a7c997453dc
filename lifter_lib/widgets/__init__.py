"""Widget apps for the notebooks (ipywidgets), one module per topic. Controllers never import this."""
