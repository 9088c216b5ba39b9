"""The arithmetic in a CppADCodeGen library's generated C (the folder harness.cpp saves beside
each library): additions and subtractions, multiplications, divisions, negations and calls
(sin, cos, sqrt, ...) in the statements of its zero-order forward function, the one the
harness times. A minus is a subtraction after an operand and a negation elsewhere, except in
front of a number, which is then a negative literal. Prints one JSON object per folder given:
{"folder": ..., "add": ..., "mul": ..., "div": ..., "neg": ..., "calls": ...}.

    python3 count_ops.py FOLDER [FOLDER ...]"""
import glob
import json
import os
import re
import sys

TOKEN = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][-+]?\d+)?)|([A-Za-z_]\w*)|(.))")


def count_statement(rhs, counts):
    previous_operand = False
    tokens = [m.groups() for m in TOKEN.finditer(rhs) if m.group(0).strip()]
    i = 0
    while i < len(tokens):
        number, name, op = tokens[i]
        if number or name:
            if name and i + 1 < len(tokens) and tokens[i + 1][2] == "(":
                counts["calls"] += 1
                previous_operand = False
            else:
                previous_operand = True
        elif op in "+-":
            if previous_operand:
                counts["add"] += 1
            elif op == "-" and i + 1 < len(tokens) and tokens[i + 1][0]:
                pass  # a negative literal
            elif op == "-":
                counts["neg"] += 1
            previous_operand = False
        elif op == "*":
            counts["mul"] += 1
            previous_operand = False
        elif op == "/":
            counts["div"] += 1
            previous_operand = False
        elif op in ")]":
            previous_operand = True
        else:  # ( [ ,
            previous_operand = False
        i += 1


def count_folder(folder):
    counts = {"add": 0, "mul": 0, "div": 0, "neg": 0, "calls": 0}
    files = sorted(f for f in glob.glob(os.path.join(folder, "*forward_zero*.c")))
    if not files:
        sys.exit(f"{folder}: no forward_zero source")
    for path in files:
        text = open(path).read()
        for statement in re.findall(r"^\s*(?:v|y|a?x)\w*\[\d+\]\s*=([^;]*);", text, re.M):
            count_statement(statement, counts)
    counts["folder"] = os.path.basename(folder.rstrip("/"))
    return counts


if __name__ == "__main__":
    for folder in sys.argv[1:]:
        print(json.dumps(count_folder(folder)))
