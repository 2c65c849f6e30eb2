from leaffab.cli import main

raise SystemExit(main())
