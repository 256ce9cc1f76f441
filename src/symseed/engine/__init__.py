"""The concolic engine: proxies, terms, decisions and the path explorer."""
