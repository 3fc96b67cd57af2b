# expect: (root) | the file is empty
