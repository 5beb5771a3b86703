"""The five-link (parallelogram) device: parameters, plant, controller-side model, closed-form oracle."""
