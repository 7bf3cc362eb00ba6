"""Measurement analysis (issue 4): logs in, identified parameters with confidence
intervals out — flow characteristics (C, b, m) from tank tests, the JIS B 8390
effective area, the receiving-tank flow of review eqs. (13)–(17) and q = f(u), the
polytropic index (eqs. 56–57), the thermal time constant / inner heat-transfer
coefficient and leaks from pressure-decay records (eqs. 18, 25–35)."""
