# scene tests: fluid
