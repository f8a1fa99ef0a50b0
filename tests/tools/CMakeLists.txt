# Command-line tests of the tool programs (tools label); added with each tool.
