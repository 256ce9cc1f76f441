from symseed.cli import console_main

console_main()
