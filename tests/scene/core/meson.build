# scene tests: core
