"""The review's applications (section 4): air-brake reservoirs (:mod:`.brake`),
exhaust-air recovery (:mod:`.recovery`) and small-scale compressed-air energy storage
(:mod:`.caes`), each a workflow on the valve–tank–valve engine with a result object whose
``to_dict()`` is what ``airtank brake|recovery|caes --json`` prints."""
