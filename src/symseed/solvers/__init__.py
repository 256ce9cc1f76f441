"""Solving path conditions: z3 and cvc5 in a killable process, and numeric search."""
