"""The valve–tank–valve engine (review §5): charge, discharge, both at once, tank-to-tank."""
