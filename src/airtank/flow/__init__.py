"""Flow through pneumatic components: ISO 6358 (C, b, m), orifices, nozzles, S/Cv/Kv,
networks of components in series and parallel.  Pure SI functions and small classes."""
