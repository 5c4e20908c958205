# scene tests: solid
