"""Plot helpers, one module per topic. Each takes an optional ``ax`` and returns what it drew."""
