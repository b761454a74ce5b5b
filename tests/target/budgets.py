"""The budgets of the firmware gates (tests/target/budgets.txt): `key value` lines, # comments."""


def read_budgets(path):
    budgets = {}
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line:
                key, value = line.split()
                budgets[key] = int(value)
    return budgets
