"""Every metric and the report renderer."""
