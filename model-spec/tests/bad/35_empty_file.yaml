# expect-field: (root)
# expect-message: the file is empty
# nothing here  # <-- here
