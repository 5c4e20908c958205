# scene tests: integrators
